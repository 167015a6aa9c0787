// placeholder until the agent module lands
