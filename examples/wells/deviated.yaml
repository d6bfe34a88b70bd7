# A deviated well: build-and-hold to 60 degrees, 4000 m MD, in field units.
# Vertical to the kick-off at 600 m, a build of 2.5 deg/30 m to 60 deg (end
# of build at 1320 m MD, 1195 m TVD), then a 60 deg tangent to TD (about
# 2535 m TVD and 2665 m departure). 9 5/8 in casing to 2800 m, 8 1/2 in open
# hole below, 11 ppg mud; a rotary BHA with two stabilisers, heavy-weight
# and 5 in drill pipe.
#
#   bondgraph torque-drag examples/wells/deviated.yaml
#   bondgraph run drilling --well examples/wells/deviated.yaml --set t_end=20
#
# deviated_survey.yaml is the same well from a survey file (deviated_survey.csv).
name: build-and-hold 60 deg

trajectory:
  profile: build_and_hold
  md: 4000 m
  kick_off: 600 m
  build_rate: 2.5 deg/30 m
  inclination: 60 deg
  azimuth: 45 deg

hole:                            # top to bottom, each to its bottom MD
  - name: 9 5/8 in 47 lb/ft casing
    bottom: 2800 m               # the shoe
    diameter: 8.681 in           # its ID
    friction: 0.20
    cased: true
  - name: 8 1/2 in open hole
    bottom: 4000 m
    diameter: 8 1/2 in
    friction: 0.30

bit:
  diameter: 8 1/2 in             # PDC
  mass: 55 kg                    # the polar moment: a disc of the bit's diameter

string:                          # from the bit up (BHA tally)
  - type: component
    name: MWD
    od: 6 3/4 in
    id: 2 13/16 in
    length: 30 ft
  - type: stabiliser             # a string stabiliser: blades 1/8 in under gauge
    gauge: 8 3/8 in
    od: 6 3/4 in
    id: 2 13/16 in
    length: 5 ft
  - type: collar
    name: 6 3/4 in drill collars
    od: 6 3/4 in
    id: 2 13/16 in
    joints: 1
    joint_length: 31 ft
  - type: stabiliser
    gauge: 8 3/8 in
    od: 6 3/4 in
    id: 2 13/16 in
    length: 5 ft
  - type: collar
    name: 6 3/4 in drill collars
    od: 6 3/4 in
    id: 2 13/16 in
    joints: 6
    joint_length: 31 ft
  - type: component
    name: drilling jar
    od: 6 1/2 in
    id: 2 3/4 in
    length: 32 ft
  - type: heavy_weight           # 5 in HWDP, 49.3 lb/ft with its tool joints
    od: 5 in
    id: 3 in
    weight: 49.3 lb/ft
    joints: 15
    joint_length: 31 ft
  - type: drill_pipe             # 5 in 19.50 lb/ft S-135 NC50: 22.6 lb/ft adjusted
    od: 5 in
    id: 4.276 in
    weight: 22.6 lb/ft
    length: 12369 ft             # 393 joints, tallied

mud:
  density: 11 ppg

bit_law:
  law: rgd                       # a drag (PDC) bit: Richard, Germay & Detournay

operating:
  rpm: 120 rpm
  wob: 15 klbf
  controller: pi
  off_bottom: 1 cm               # the schedule starts with the bit above bottom

schedule:                        # start rotating off bottom, then tag and apply weight
  - {t: 0 s, rpm: 0 rpm, wob: 0 kN}
  - {t: 10 s, rpm: 120 rpm, wob: 0 kN}
  - {t: 15 s, rpm: 120 rpm, wob: 0 kN}
  - {t: 35 s, rpm: 120 rpm, wob: 15 klbf}

torque_drag:                     # bondgraph torque-drag
  bit_torque: 3500 ft*lbf        # on bottom: about mu WOB d / 3 with mu = 1 (a PDC)
  friction_factors: [0.1, 0.2, 0.3, 0.4]
