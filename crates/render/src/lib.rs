//! Figures (stub; being written).
