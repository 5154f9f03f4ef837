# jointsynth::bridge — Bullet, FCL and OSMesa behind our own types.
