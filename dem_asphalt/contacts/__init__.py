"""Contact laws, one module per law; each a frozen dataclass with a readable NumPy reference."""

from .binder_film import BinderFilmContact, ContactForces, ContactHistory
from .burgers import BurgersContact, BurgersHistory
from .simulate import ContactResult, simulate_contact, simulate_contact_under_load

__all__ = ["BinderFilmContact", "BurgersContact", "BurgersHistory", "ContactForces", "ContactHistory",
           "ContactResult", "simulate_contact", "simulate_contact_under_load"]
