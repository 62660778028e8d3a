pose: npose
heading_deg: 0
mountings: {}
