# jointsynth::sim — poses, scene files, the contact search, the optimiser and the step loop.
