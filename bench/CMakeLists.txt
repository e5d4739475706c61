# Benchmarks: built with the project, run by hand or by bench/run.sh; never part of ctest.
