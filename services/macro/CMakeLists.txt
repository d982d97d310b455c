# Macro scope (SPEC §8): the cognitive map and the planners as pure cores, the planner service.
felis_add_parts(cognitive_map planner)
