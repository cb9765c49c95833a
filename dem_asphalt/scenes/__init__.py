"""Scenes built on the engine: packing so far."""

from .packing import SettleResult, random_gas, settle

__all__ = ["SettleResult", "random_gas", "settle"]
