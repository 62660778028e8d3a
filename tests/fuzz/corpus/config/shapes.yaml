server: !!map { name: !!str x, skeleton_rate_hz: "30", status_period_s: .inf }
dds: { domain: 1e3, udp: { interfaces: [[1, 2]] } }
[a]: 1
? { b: 1 }
: 2
