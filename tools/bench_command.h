#pragma once
// `blobcast bench ...`: benchmarks that print figures and ratios.
namespace bc {
int run_bench_command(int argc, char** argv, int first);
}
