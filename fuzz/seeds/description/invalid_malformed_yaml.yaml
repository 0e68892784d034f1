name: planar4
motion: [planar
gravity: [0, -9.81]
