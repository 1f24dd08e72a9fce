"""Pure physical models over numpy arrays, SI units, no I/O and no config objects."""
