# A 10 x 8 m serpentine maze at 5 cm/cell (ROS map_server format), the one the tests build
# (tests/grid/test_maps.h, MakeMaze; a test checks they agree): 0.2 m outer walls, wall A
# (y 2.5-2.7) from the left wall to x = 7.6, wall B (y 5.1-5.3) from x = 2.4 to the right wall.
# From (1.2, 1.3) to (8.8, 6.6) the MPC alone stalls under wall B; the global path goes round.
image: "maze.pgm"
resolution: 0.05
origin: [0, 0, 0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
mode: trinary
