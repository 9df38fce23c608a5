"""The baking library: OpenCL runtime, program cache, grids, bakes and writers."""
