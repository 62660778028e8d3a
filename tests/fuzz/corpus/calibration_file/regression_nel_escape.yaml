pose: "\u2028"
heading_deg: 360
mountings: { segments\ud8os: [1, 0, 0, 0], "\u4085x": [1, 0, 0, 0], "\N00": [-1, 0, 0, 0] }
