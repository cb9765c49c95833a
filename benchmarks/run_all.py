"""Run the benchmarks that need no peer codes and write their tables to benchmarks/out/.

The side-by-side runs against LIGGGHTS and YADE are separate: ``python benchmarks/peers_pour.py``;
the paper-size gyratory's cost per step (settles 5000 stones first, minutes):
``python benchmarks/paper_size_step.py``; the paper-size test run with uniform and graded mass
scaling: ``python benchmarks/paper_gyratory.py``; the gyratory levers on an ensemble of seeds
(about 40 minutes): ``python benchmarks/gyratory_levers.py``; the contact-end rule (D19) on the
quick gyratory test (about 6 minutes): ``python benchmarks/contact_end.py``.
"""

import engine_scaling
import feature_cost
import kernel_throughput
import lee_radok_speed_error

if __name__ == "__main__":
    kernel_throughput.main([])
    lee_radok_speed_error.main([])
    feature_cost.main([])
    engine_scaling.main([])
