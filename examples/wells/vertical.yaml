# The drilling case's default well (bondgraph_models.drilling.DEFAULTS) as a
# well file: a vertical 12 1/4 in hole, 2300 m of 5 in drill pipe, 140 m of
# heavy-weight pipe and 180 m of 8 in drill collars with two stabilisers,
# 1200 kg/m^3 (10 ppg) mud and the velocity-weakening bit.
# `bondgraph run drilling --well examples/wells/vertical.yaml` runs the same
# model as `bondgraph run drilling`.
name: vertical default

trajectory:
  profile: vertical
  md: 2620 m

hole:                       # top to bottom, each to its bottom MD
  - name: 13 3/8 in surface casing
    bottom: 1000 m          # the casing shoe
    diameter: 12.415 in     # the casing's ID (68 lb/ft)
    friction: 0.2
    cased: true
  - name: 12 1/4 in open hole
    bottom: 2620 m
    diameter: 12.25 in
    friction: 0.3           # the drilling model's wall friction at the stations

bit:
  diameter: 12 1/4 in
  mass: 500 kg              # the body lumped at the bit (bit, near-bit subs)
  inertia: 6 kg*m^2

string:                     # from the bit up
  - type: collar
    od: 8 in
    id: 2 13/16 in
    length: 18 m
  - type: stabiliser
    gauge: 12 1/8 in        # 1/8 in under gauge
  - type: collar
    od: 8 in
    id: 2 13/16 in
    length: 18 m
  - type: stabiliser
    gauge: 12 1/8 in
  - type: collar
    od: 8 in
    id: 2 13/16 in
    length: 144 m
  - type: heavy_weight
    od: 5 in
    id: 3 in
    length: 140 m
  - type: drill_pipe        # API 5DP 5 in 19.50 lb/ft body
    od: 5 in
    id: 4.276 in
    length: 2300 m

mud:
  density: 1200 kg/m^3      # 10 ppg is 1198 kg/m^3

bit_law:
  law: velocity_weakening   # Navarro-Lopez & Cortes (2007)
  mu_static: 0.8
  mu_coulomb: 0.5
  gamma: 0.9

operating:
  rpm: 60 rpm
  wob: 97347 N
  controller: pi
