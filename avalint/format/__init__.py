"""The AVA v1 format: the codec (layout, decode, encode, PackBits), the model, pointers and the codes."""
