// placeholder until the hw module lands
