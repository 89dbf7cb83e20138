# A ROS map_server map (docs/SIMULATOR.md): a 10 m x 8 m lab with a door in
# its east wall and a table; `ilmr-run --world examples/maps/lab.yaml TASK`.
image: lab.pgm
resolution: 0.05
origin: [-1.0, -4.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
