image: map.pgm
mode: scale
resolution: 0.05
origin: [-13.250000, -5.400000, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
