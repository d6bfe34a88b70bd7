# The well of deviated.yaml with its trajectory from a survey listing
# (deviated_survey.csv: MD in ft, stations every 100 ft) instead of the
# synthetic profile; everything else as there.
name: build-and-hold 60 deg (survey)

trajectory:
  survey: deviated_survey.csv    # relative to this file; the header gives the units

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
