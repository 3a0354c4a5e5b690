%YAML:1.0
---
# Default face rig of facecap's generated default head (src/facecap/face/default_head.h):
# Parke and Waters' 18 linear muscles (left = the subject's left, x > 0), the jaw (mouth
# opening), the two eyelids and 48 markers. Face frame: origin at the head's centre at eye level,
# x toward the subject's left, y up, z out through the nose; millimetres, radians.
# Marker positions are snapped to the nearest surface point when the rig is loaded.
max_marker_distance_mm: 2.0
muscles:
  - { name: zygomatic_major_left, attachment_mm: [ 60.00, -24.00, 50.01 ], insertion_mm: [ 25.00, -67.00, 78.64 ],
      zone_angle_rad: 0.40, falloff_start_mm: 56.2, falloff_end_mm: 78.4, strength_mm: 10.0 }
  - { name: zygomatic_major_right, attachment_mm: [ -60.00, -24.00, 50.02 ], insertion_mm: [ -25.00, -67.00, 78.65 ],
      zone_angle_rad: 0.40, falloff_start_mm: 56.2, falloff_end_mm: 78.4, strength_mm: 10.0 }
  - { name: angular_depressor_left, attachment_mm: [ 31.00, -96.00, 38.60 ], insertion_mm: [ 25.00, -70.00, 77.85 ],
      zone_angle_rad: 0.40, falloff_start_mm: 42.7, falloff_end_mm: 59.5, strength_mm: 7.0 }
  - { name: angular_depressor_right, attachment_mm: [ -31.00, -96.00, 38.60 ], insertion_mm: [ -25.00, -70.00, 77.85 ],
      zone_angle_rad: 0.40, falloff_start_mm: 42.7, falloff_end_mm: 59.5, strength_mm: 7.0 }
  - { name: frontalis_inner_left, attachment_mm: [ 12.00, 60.00, 76.96 ], insertion_mm: [ 12.00, 24.00, 91.03 ],
      zone_angle_rad: 0.45, falloff_start_mm: 38.7, falloff_end_mm: 51.7, strength_mm: 8.0 }
  - { name: frontalis_inner_right, attachment_mm: [ -12.00, 60.00, 76.96 ], insertion_mm: [ -12.00, 24.00, 91.03 ],
      zone_angle_rad: 0.45, falloff_start_mm: 38.7, falloff_end_mm: 51.7, strength_mm: 8.0 }
  - { name: frontalis_major_left, attachment_mm: [ 28.00, 62.00, 71.84 ], insertion_mm: [ 28.00, 26.00, 86.47 ],
      zone_angle_rad: 0.45, falloff_start_mm: 38.9, falloff_end_mm: 51.9, strength_mm: 8.0 }
  - { name: frontalis_major_right, attachment_mm: [ -28.00, 62.00, 71.84 ], insertion_mm: [ -28.00, 26.00, 86.44 ],
      zone_angle_rad: 0.45, falloff_start_mm: 38.8, falloff_end_mm: 51.8, strength_mm: 8.0 }
  - { name: frontalis_outer_left, attachment_mm: [ 46.00, 58.00, 60.67 ], insertion_mm: [ 44.00, 24.00, 77.09 ],
      zone_angle_rad: 0.40, falloff_start_mm: 37.8, falloff_end_mm: 50.8, strength_mm: 7.0 }
  - { name: frontalis_outer_right, attachment_mm: [ -46.00, 58.00, 60.67 ], insertion_mm: [ -44.00, 24.00, 77.09 ],
      zone_angle_rad: 0.40, falloff_start_mm: 37.8, falloff_end_mm: 50.8, strength_mm: 7.0 }
  - { name: secondary_frontalis_left, attachment_mm: [ 22.00, 66.00, 72.69 ], insertion_mm: [ 38.00, 30.00, 79.26 ],
      zone_angle_rad: 0.35, falloff_start_mm: 39.9, falloff_end_mm: 51.9, strength_mm: 6.0 }
  - { name: secondary_frontalis_right, attachment_mm: [ -22.00, 66.00, 72.70 ], insertion_mm: [ -38.00, 30.00, 79.25 ],
      zone_angle_rad: 0.35, falloff_start_mm: 39.9, falloff_end_mm: 51.9, strength_mm: 6.0 }
  - { name: labii_nasi_left, attachment_mm: [ 20.00, -14.00, 79.73 ], insertion_mm: [ 20.00, -62.00, 85.42 ],
      zone_angle_rad: 0.35, falloff_start_mm: 43.5, falloff_end_mm: 60.4, strength_mm: 6.0 }
  - { name: labii_nasi_right, attachment_mm: [ -20.00, -14.00, 79.74 ], insertion_mm: [ -20.00, -62.00, 85.42 ],
      zone_angle_rad: 0.35, falloff_start_mm: 43.5, falloff_end_mm: 60.4, strength_mm: 6.0 }
  - { name: inner_labii_nasi_left, attachment_mm: [ 9.00, -14.00, 85.52 ], insertion_mm: [ 12.00, -46.00, 99.67 ],
      zone_angle_rad: 0.35, falloff_start_mm: 31.6, falloff_end_mm: 45.1, strength_mm: 5.0 }
  - { name: inner_labii_nasi_right, attachment_mm: [ -9.00, -14.00, 85.49 ], insertion_mm: [ -12.00, -46.00, 99.90 ],
      zone_angle_rad: 0.35, falloff_start_mm: 31.7, falloff_end_mm: 45.2, strength_mm: 5.0 }
  - { name: lateral_corrugator_left, attachment_mm: [ 8.00, 12.00, 84.38 ], insertion_mm: [ 26.00, 24.00, 88.12 ],
      zone_angle_rad: 0.50, falloff_start_mm: 20.9, falloff_end_mm: 31.0, strength_mm: 6.0 }
  - { name: lateral_corrugator_right, attachment_mm: [ -8.00, 12.00, 84.36 ], insertion_mm: [ -26.00, 24.00, 88.12 ],
      zone_angle_rad: 0.50, falloff_start_mm: 20.9, falloff_end_mm: 31.0, strength_mm: 6.0 }
jaw: { hinge_mm: [ 0, -30, -8 ], axis: [ 1, 0, 0 ], max_angle_rad: 0.35, lip_line_y_mm: -68,
       mouth_half_width_mm: 24, inner_blend_mm: 0.35, outer_blend_mm: 20,
       back_fade_start_mm: -30, back_fade_end_mm: 40 }
eyelids:
  - { name: eyelid_left, center_mm: [ 32, 0, 66 ], half_width_mm: 12.5, upper_margin_rad: 0.42,
      lower_margin_rad: 0.30, upper_meet: 0.25, lower_meet: 0.2, upper_reach_rad: 1.0,
      lower_reach_rad: 0.8, fade_start_mm: 18, fade_end_mm: 28 }
  - { name: eyelid_right, center_mm: [ -32, 0, 66 ], half_width_mm: 12.5, upper_margin_rad: 0.42,
      lower_margin_rad: 0.30, upper_meet: 0.25, lower_meet: 0.2, upper_reach_rad: 1.0,
      lower_reach_rad: 0.8, fade_start_mm: 18, fade_end_mm: 28 }
markers:
  - { name: forehead_center, group: rigid, role: forehead, diameter_mm: 6, position_mm: [ 0.00, 72.00, 79.43 ] }
  - { name: forehead_left, group: rigid, role: forehead_left, diameter_mm: 6, position_mm: [ 26.00, 70.00, 75.53 ] }
  - { name: forehead_right, group: rigid, role: forehead_right, diameter_mm: 6, position_mm: [ -26.00, 70.00, 75.53 ] }
  - { name: forehead_outer_left, group: rigid, role: forehead_left, diameter_mm: 6, position_mm: [ 50.00, 64.00, 58.82 ] }
  - { name: forehead_outer_right, group: rigid, role: forehead_right, diameter_mm: 6, position_mm: [ -50.00, 64.00, 58.82 ] }
  - { name: nose_bridge, group: rigid, role: nose_bridge, diameter_mm: 6, position_mm: [ 0.00, 4.00, 94.63 ] }
  - { name: temple_left, group: rigid, role: temple_left, diameter_mm: 6, position_mm: [ 68.00, 14.00, 42.14 ] }
  - { name: temple_right, group: rigid, role: temple_right, diameter_mm: 6, position_mm: [ -68.00, 14.00, 42.16 ] }
  - { name: forehead_mid_left, group: forehead_left, role: mid, diameter_mm: 6, position_mm: [ 15.00, 44.00, 86.19 ] }
  - { name: forehead_mid_right, group: forehead_right, role: mid, diameter_mm: 6, position_mm: [ -15.00, 44.00, 86.19 ] }
  - { name: forehead_lateral_left, group: forehead_left, role: lateral, diameter_mm: 6, position_mm: [ 38.00, 42.00, 77.96 ] }
  - { name: forehead_lateral_right, group: forehead_right, role: lateral, diameter_mm: 6, position_mm: [ -38.00, 42.00, 77.96 ] }
  - { name: brow_inner_left, group: brow_left, role: inner, diameter_mm: 6, position_mm: [ 14.00, 24.00, 92.91 ] }
  - { name: brow_inner_right, group: brow_right, role: inner, diameter_mm: 6, position_mm: [ -14.00, 24.00, 92.91 ] }
  - { name: brow_middle_left, group: brow_left, role: middle, diameter_mm: 6, position_mm: [ 28.00, 27.00, 87.96 ] }
  - { name: brow_middle_right, group: brow_right, role: middle, diameter_mm: 6, position_mm: [ -28.00, 27.00, 87.95 ] }
  - { name: brow_outer_left, group: brow_left, role: outer, diameter_mm: 6, position_mm: [ 42.00, 24.00, 80.80 ] }
  - { name: brow_outer_right, group: brow_right, role: outer, diameter_mm: 6, position_mm: [ -42.00, 24.00, 80.81 ] }
  - { name: eye_left_inner_canthus, group: eye_left, role: inner_canthus, diameter_mm: 4, position_mm: [ 16.00, 0.00, 84.96 ] }
  - { name: eye_right_inner_canthus, group: eye_right, role: inner_canthus, diameter_mm: 4, position_mm: [ -16.00, 0.00, 84.96 ] }
  - { name: eye_left_outer_canthus, group: eye_left, role: outer_canthus, diameter_mm: 4, position_mm: [ 48.00, 1.00, 70.28 ] }
  - { name: eye_right_outer_canthus, group: eye_right, role: outer_canthus, diameter_mm: 4, position_mm: [ -48.00, 1.00, 70.28 ] }
  - { name: eye_left_upper_lid, group: eye_left, role: upper_lid, diameter_mm: 3, position_mm: [ 32.00, 7.50, 77.78 ] }
  - { name: eye_right_upper_lid, group: eye_right, role: upper_lid, diameter_mm: 3, position_mm: [ -32.00, 7.50, 77.78 ] }
  - { name: eye_left_lower_lid, group: eye_left, role: lower_lid, diameter_mm: 3, position_mm: [ 32.00, -6.00, 78.59 ] }
  - { name: eye_right_lower_lid, group: eye_right, role: lower_lid, diameter_mm: 3, position_mm: [ -32.00, -6.00, 78.59 ] }
  - { name: mouth_corner_left, group: mouth, role: corner_left, diameter_mm: 6, position_mm: [ 27.00, -68.00, 77.89 ] }
  - { name: mouth_corner_right, group: mouth, role: corner_right, diameter_mm: 6, position_mm: [ -27.00, -68.00, 77.58 ] }
  - { name: mouth_upper_left, group: mouth, role: upper_left, diameter_mm: 5, position_mm: [ 10.00, -64.60, 95.80 ] }
  - { name: mouth_upper_right, group: mouth, role: upper_right, diameter_mm: 5, position_mm: [ -10.00, -64.60, 95.79 ] }
  - { name: mouth_lower_left, group: mouth, role: lower_left, diameter_mm: 5, position_mm: [ 10.00, -72.20, 94.18 ] }
  - { name: mouth_lower_right, group: mouth, role: lower_right, diameter_mm: 5, position_mm: [ -10.00, -72.20, 94.18 ] }
  - { name: cheekbone_left, group: cheek_left, role: cheekbone, diameter_mm: 6, position_mm: [ 46.00, -22.00, 78.70 ] }
  - { name: cheekbone_right, group: cheek_right, role: cheekbone, diameter_mm: 6, position_mm: [ -46.00, -22.00, 78.70 ] }
  - { name: cheek_lower_left, group: cheek_left, role: lower, diameter_mm: 6, position_mm: [ 44.00, -58.00, 64.65 ] }
  - { name: cheek_lower_right, group: cheek_right, role: lower, diameter_mm: 6, position_mm: [ -44.00, -58.00, 64.65 ] }
  - { name: nasolabial_upper_left, group: nasolabial_left, role: upper, diameter_mm: 6, position_mm: [ 23.00, -50.00, 85.35 ] }
  - { name: nasolabial_upper_right, group: nasolabial_right, role: upper, diameter_mm: 6, position_mm: [ -23.00, -50.00, 85.38 ] }
  - { name: nasolabial_lower_left, group: nasolabial_left, role: lower, diameter_mm: 6, position_mm: [ 34.00, -67.00, 72.13 ] }
  - { name: nasolabial_lower_right, group: nasolabial_right, role: lower, diameter_mm: 6, position_mm: [ -34.00, -67.00, 72.13 ] }
  - { name: nose_ala_left, group: nose, role: ala_left, diameter_mm: 5, position_mm: [ 15.00, -44.00, 98.00 ] }
  - { name: nose_ala_right, group: nose, role: ala_right, diameter_mm: 5, position_mm: [ -15.00, -44.00, 98.00 ] }
  - { name: chin_center, group: chin, role: center, diameter_mm: 6, position_mm: [ 0.00, -102.00, 80.45 ] }
  - { name: chin_upper, group: chin, role: mentolabial, diameter_mm: 6, position_mm: [ 0.00, -86.00, 81.17 ] }
  - { name: jaw_left, group: jaw, role: angle_left, diameter_mm: 6, position_mm: [ 40.00, -84.00, 45.10 ] }
  - { name: jaw_right, group: jaw, role: angle_right, diameter_mm: 6, position_mm: [ -40.00, -84.00, 45.08 ] }
  - { name: jaw_front_left, group: jaw, role: front_left, diameter_mm: 6, position_mm: [ 28.00, -100.00, 42.49 ] }
  - { name: jaw_front_right, group: jaw, role: front_right, diameter_mm: 6, position_mm: [ -28.00, -100.00, 42.49 ] }
