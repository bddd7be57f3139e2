# A 12 x 9 m room at 5 cm/cell (ROS map_server format): 0.2 m outer walls, two round pillars
# (r = 0.35 m at (4, 3) and (8, 6)), a square pillar at (8.5, 2.5), a 2.5 m wall stub at x = 3
# from the top wall and an unknown patch in the lower-right corner. The map frame's origin is
# the room's lower-left corner.
image: atrium.pgm
resolution: 0.05
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
mode: trinary
