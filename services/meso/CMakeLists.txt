# Meso scope (SPEC §7): localization and mapping from the topology; pure cores plus thin services.
felis_add_parts(localization behavior)
