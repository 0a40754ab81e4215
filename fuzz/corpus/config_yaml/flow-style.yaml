{enhance: {msrcr: {sigmas: [3, 9]}}, guidance: {dead_band: 0.2}}
