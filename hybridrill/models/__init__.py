"""The model files of the paper reproduction, shipped with the package (also in examples/)."""
