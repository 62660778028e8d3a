server: { name: "caf\u00e9 \x01 \ud800" }
skeleton: { segments: [ { name: "\n", sensor: "\t" } ] }
