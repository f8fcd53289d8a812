//! File formats of bhf-stitch (stub; being written).
