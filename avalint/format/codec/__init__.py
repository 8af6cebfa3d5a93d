"""Bytes <-> model for AVA v1: layout, decode, encode and the PackBits texture codec."""
