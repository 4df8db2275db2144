name: hip
initial: {hip_height_m: 0.05, r_m: 0.3}
expect: {min_leg_radius_m: {min: 0.4, max: 0.2}}
