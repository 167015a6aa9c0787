// placeholder until the render module lands
