# An example zone file, as `birdseye-calib zone` writes it for one camera (here zone1 of the
# demo world). The node reads it with --zone. camera: the lens (model pinhole|fisheye, image size
# px, fx fy cx cy px, distortion coefficients in OpenCV order). polygon_from_camera: the
# camera's pose, rotation row-major and translation in metres (OpenCV camera frame to polygon
# frame). polygon_from_image: the published method's floor homography (undistorted pixels to
# polygon x, y). tags_used: the floor and landmark tags that agreed; residual_px/residual_mm:
# their RMS reprojection (px) and corner error on the floor (mm).
# birdseye zone file, written by birdseye-calib zone. Camera frame: OpenCV (x right,
# y down, z forward); polygon frame: metres, origin lower-left, z up.
name: zone1
calibration_id: dbdd84805d701144
camera:
  model: pinhole
  image_width: 960
  image_height: 540
  fx_fy_cx_cy: [711.82222222222208, 711.11111111111109, 481.5881761945671, 271.3167409177463]
  distortion: [-0.080000000000000002, 0.014999999999999999, -0.00022312533133661636, 0.00029942430927916414, 0]
polygon_from_camera:
  rotation: [0.99992007545626393, -0.010569160382748443, 0.0069379786929442844, -0.010516651221738234, -0.99991610673691489, -0.0075617150945652975, 0.0070173176228756403, 0.0074881464258386892, -0.99994734107176153]
  translation: [1.2637869831291686, 0.91445341327793583, 1.9999718308879741]
polygon_from_image: [0.0027776453247249414, -4.4402752719413308e-05, -0.057380034996086522, -3.8157860709183688e-05, -0.0028016320100041959, 1.6711097683360399, -9.2196867130874896e-06, -1.1007345170697639e-05, 1]
tags_used: [0, 1, 2, 3, 4, 5, 6, 9]
residual_px: 0.15633613644297645
residual_mm: 0.44790430911768753
