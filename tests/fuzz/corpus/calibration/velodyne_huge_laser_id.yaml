lasers:
  - {laser_id: 1e30, rot_correction: 0.0, vert_correction: 0.1}
