name: bare
motion: planar
