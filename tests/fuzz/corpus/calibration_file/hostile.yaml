pose: &p npose
heading_deg: .nan
mountings: &m { a: *m }
