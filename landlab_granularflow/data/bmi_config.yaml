shallow_granular_flow:
  rheology: savage_hutter
  basal_friction_angle: 20.0
  internal_friction_angle: 30.0
clock: {start: 0.0, stop: 4.0, step: 1.0}
grid:
  RasterModelGrid:
    - [20, 30]
    - xy_spacing: 5.0
    - fields:
        node:
          topographic__elevation:
            plane:
              - normal: [0.5, 0.0, 1.0]
          granular_flow__depth:
            constant:
              - value: 0.0
