"""Scenes built on the engine: packing, and the paper's laboratory tests (§9)."""

from .cft import CFTResult, CompactionFlowTest
from .creep import CreepResult, CreepTest
from .gyratory import CONVERGED_SCALING, GyratoryCompaction, GyratoryResult
from .packing import SettleResult, random_gas, settle
from .sample import (
    MixMaterials,
    Sample,
    binder_film_law,
    copy_sample,
    hertz_control_law,
    inertial_number,
    perturb_positions,
    prepare_sample,
    quasi_static_mass_scaling,
    relaxation_number,
    with_twist,
)

__all__ = ["CONVERGED_SCALING", "CFTResult", "CompactionFlowTest", "CreepResult", "CreepTest",
           "GyratoryCompaction", "copy_sample",
           "GyratoryResult", "MixMaterials", "Sample", "SettleResult", "binder_film_law",
           "hertz_control_law", "inertial_number", "perturb_positions", "prepare_sample",
           "quasi_static_mass_scaling", "random_gas", "relaxation_number", "settle", "with_twist"]
