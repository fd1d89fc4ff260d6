units: m
tag_family: tag36h11
polygon: {width: 6.0, length: 4.0}
floor_tags:
  - {id: 0, size: 0.16, x: 0.20, y: 0.20}
  - {id: 1, size: 0.16, x: 1.20, y: 0.20, yaw: 0.0}
  - {id: 2, size: 0.16, x: 2.20, y: 0.20}
  - {id: 3, size: 0.16, x: 0.20, y: 1.20}
  - {id: 4, size: 0.16, x: 1.20, y: 1.20}
  - {id: 5, size: 0.16, x: 2.20, y: 1.20}
landmarks:
  - {id: 50, size: 0.16, position: [3.0, 4.0, 0.5], rpy: [1.5707963267948966, 0, 0]}
lanes:
  - {name: outer, width: 0.30, centre: [[0.5, 0.5], [5.5, 0.5], [5.5, 3.5], [0.5, 3.5], [0.5, 0.5]]}
regions:
  - {name: parking, outline: [[2.6, 1.6], [3.4, 1.6], [3.4, 2.4], [2.6, 2.4]]}
lines:
  - {name: finish, points: [[3.0, 0.0], [3.0, 1.0]]}
robots:
  - {name: r1, tag: 100, size: 0.10, height: 0.12}
  - {name: r2, tag: 101, size: 0.10, height: 0.08, yaw_offset: 1.5707963267948966, radius: 0.09}
