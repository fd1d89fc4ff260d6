# birdseye field layout: the polygon, its surveyed tags and the robots. Metres and radians, in
# the polygon frame: origin at the polygon's lower-left corner, x right, y up seen from above,
# z up. Tag size is always the edge of the black square.
units: m                      # only metres
tag_family: tag36h11          # only tag36h11
polygon: {width: 6.0, length: 4.0}   # extent along x and y, m (for drawing and overlays)

floor_tags:                   # flat on the floor, printed face up, surveyed
  # x, y: the black square's lower-left corner as printed (upright); yaw: the tag's x axis
  # against polygon +x, counter-clockwise, rad (default 0)
  - {id: 0, size: 0.16, x: 0.20, y: 0.20}
  - {id: 1, size: 0.16, x: 1.20, y: 0.20, yaw: 0.0}
  - {id: 2, size: 0.16, x: 2.20, y: 0.20}
  - {id: 3, size: 0.16, x: 0.20, y: 1.20}
  - {id: 4, size: 0.16, x: 1.20, y: 1.20}
  - {id: 5, size: 0.16, x: 2.20, y: 1.20}

landmarks:                    # tags off the floor (walls, posts) with a full surveyed pose
  # position: the tag centre, m; orientation of the tag frame (x right and y up as printed,
  # z out of the face) as quaternion [w, x, y, z] or rpy [roll, pitch, yaw] (R = Rz Ry Rx), rad
  - {id: 50, size: 0.16, position: [3.0, 4.0, 0.5], rpy: [1.5707963267948966, 0, 0]}

lanes:                        # driving lanes: centre polyline [[x, y], ...] and width, m
  - {name: outer, width: 0.30, centre: [[0.5, 0.5], [5.5, 0.5], [5.5, 3.5], [0.5, 3.5], [0.5, 0.5]]}

regions:                      # named floor areas: closed outline [[x, y], ...], m
  - {name: parking, outline: [[2.6, 1.6], [3.4, 1.6], [3.4, 2.4], [2.6, 2.4]]}

lines:                        # named segments [[x, y], [x, y]], m: crossing one is an event
  - {name: finish, points: [[3.0, 0.0], [3.0, 1.0]]}

# background: an image of the floor drawn under the map: lower-left corner at (x, y), width in m
# (height from the image's aspect ratio); the path is relative to this file unless absolute.
# background: {image: floor.png, x: 0.0, y: 0.0, width: 6.0}

robots:                       # each carries one tag on top, face up
  # tag: its id; size: its black square, m; height: the tag plane above the floor, m;
  # yaw_offset: robot heading = tag yaw + yaw_offset, rad (default 0);
  # radius: footprint radius for contact events and drawing, m (default 0: unknown)
  - {name: r1, tag: 100, size: 0.10, height: 0.12}
  - {name: r2, tag: 101, size: 0.10, height: 0.08, yaw_offset: 1.5707963267948966, radius: 0.09}
