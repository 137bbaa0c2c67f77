//! The faulty EMA FMU.
