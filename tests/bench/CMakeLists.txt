# Google Benchmark binaries (added below)
