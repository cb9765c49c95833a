"""Run the benchmarks that need no peer codes and write their tables to benchmarks/out/.

The side-by-side runs against LIGGGHTS and YADE are separate: ``python benchmarks/peers_pour.py``;
the paper-size gyratory's cost per step (settles 5000 stones first, minutes):
``python benchmarks/paper_size_step.py``.
"""

import engine_scaling
import feature_cost
import gyratory_mass_scaling
import kernel_throughput
import lee_radok_speed_error

if __name__ == "__main__":
    kernel_throughput.main([])
    lee_radok_speed_error.main([])
    feature_cost.main([])
    engine_scaling.main([])
    gyratory_mass_scaling.main([])
