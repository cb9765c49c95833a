"""Run every benchmark and write its tables to benchmarks/out/."""

import kernel_throughput
import lee_radok_speed_error

if __name__ == "__main__":
    kernel_throughput.main([])
    lee_radok_speed_error.main([])
