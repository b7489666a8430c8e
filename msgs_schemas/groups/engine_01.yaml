# Measuring blocks of the engine ECU, address 01 (KWP2000 service 0x21).
# Group contents: shared/reference/can_vw_pq.md ("Engine (address 01), TDI: 001 = rpm, injected
# quantity, sensor voltage, coolant; 002 = rpm, pedal %, switch status, coolant", from public
# VCDS logs). Formula types: the facts' formula table (0x10 bit field: KWP1281 convention, ~).
# source: a can_bridge.plant_quantities name, or const:<value> where the plant models nothing.
address: 0x01
part_number: "038906019HIL"      # ours, not a real part number
component: "1,9l R4 EDC HIL"     # ours
groups:
  1:
    - {name: "Engine speed", unit: "/min", formula: 0x01, source: engine_speed_rpm}
    - {name: "Injected quantity", unit: "mg/H", formula: 0x31, source: injected_quantity_mg_stroke}
    - {name: "Modulating piston sensor voltage", unit: "V", formula: 0x06, source: "const:1.45"}
    - {name: "Coolant temperature", unit: "C", formula: 0x05, source: coolant_temp_c}
  2:
    - {name: "Engine speed", unit: "/min", formula: 0x01, source: engine_speed_rpm}
    - {name: "Accelerator position", unit: "%", formula: 0x02, source: accelerator_pedal_percent}
    - {name: "Operating condition", unit: "bits", formula: 0x10, source: switch_bits}
    - {name: "Coolant temperature", unit: "C", formula: 0x05, source: coolant_temp_c}
