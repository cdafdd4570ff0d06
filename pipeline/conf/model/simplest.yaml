# The paper's model: the simplest walking model, passive (walker.models.simplest). No parameters:
# its keys model.hip_stiffness etc. stay null (they belong to model=controlled).
name: simplest
