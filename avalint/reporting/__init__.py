"""Data in, text and images out: the reporters, the pictures, the baseline and provenance."""
