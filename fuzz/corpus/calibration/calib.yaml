%YAML:1.0
---
image_width: 64
image_height: 48
K1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 300., 0., 32., 0., 300., 24., 0., 0., 1. ]
D1: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
K2: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 300., 0., 32., 0., 300., 24., 0., 0., 1. ]
D2: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
K3: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 300., 0., 32., 0., 300., 24., 0., 0., 1. ]
D3: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
R12: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]
T12: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -0.1, 0., 0. ]
R13: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]
T13: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -0.2, 0., 0. ]
R1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]
R2: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]
R3: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]
P1: !!opencv-matrix
   rows: 3
   cols: 4
   dt: d
   data: [ 300., 0., 32., 0., 0., 300., 24., 0., 0., 0., 1., 0. ]
P2: !!opencv-matrix
   rows: 3
   cols: 4
   dt: d
   data: [ 300., 0., 32., -30., 0., 300., 24., 0., 0., 0., 1., 0. ]
P3: !!opencv-matrix
   rows: 3
   cols: 4
   dt: d
   data: [ 300., 0., 32., -60., 0., 300., 24., 0., 0., 0., 1., 0. ]
Q: !!opencv-matrix
   rows: 4
   cols: 4
   dt: d
   data: [ 1., 0., 0., -32., 0., 1., 0., -24., 0., 0., 0., 300., 0., 0., 5., 0. ]
ratio: 2.
views: 10
rms_camera1: 0.1
rms_camera2: 0.1
rms_camera3: 0.1
rms_stereo_12: 0.1
rms_stereo_13: 0.1
