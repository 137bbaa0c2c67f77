//! FMI 2.0 modelDescription types and writer.
