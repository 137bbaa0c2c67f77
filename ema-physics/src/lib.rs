//! The EMA physics: see docs/architecture.md.
