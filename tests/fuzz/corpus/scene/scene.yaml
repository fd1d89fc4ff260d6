# birdseye simulated zone scene (birdseye-sim zone)
width: 1280
height: 720
model: pinhole
hfov_deg: 70
camera_height: 2.2000000000000002
tilt_deg: 4
floor_tag_size: 0.12
robot_tag_size: 0.10000000000000001
robots: 3
max_speed: 1
fps: 30
seed: 1
supersample: 4
blur_sigma_px: 0
noise_sigma: 0
