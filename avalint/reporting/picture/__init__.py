"""Pictures of a model, its textures and its findings (R15): numpy for the raster, Pillow for PNG."""
