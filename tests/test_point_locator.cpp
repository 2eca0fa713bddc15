// placeholder: tests land with their stage
