//! The monitor FMU.
