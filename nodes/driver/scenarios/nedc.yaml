name: nedc
description: The NEDC (UN ECE R83) followed by the speed-tracking driver, for strategy comparisons in the full graph.
drive_cycle: nedc
