# birdseye simulated multi-zone world
kind: world
zones_x: 3
zones_y: 2
zone_width: 2
overlap: 0.5
width: 960
height: 540
camera_height: 2
floor_tag_size: 0.12
robot_tag_size: 0.10000000000000001
robots: 3
max_speed: 1
fps: 10
seed: 1
supersample: 4
blur_sigma_px: 0
noise_sigma: 0
bumps:
  - {t: 1.5, zone: zone2, dy: 0.02, droll: 1}
