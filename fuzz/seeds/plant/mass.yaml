platform: { mass: 34.5 }
