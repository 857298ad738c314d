"""shapemorph: automatic 2D shape morphing."""
