# Benchmark programs (added with the pipeline).
