# Example programs and inputs (added with the pipeline).
