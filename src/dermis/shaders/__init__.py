"""The shader library: GLSL and HLSL files, and the Python that assembles and feeds them.

The ``.glsl``/``.vert``/``.frag`` files here (and the HLSL port in ``hlsl/``) are the shading code
the renderer runs and the skin kit exports. Beside them:

- :mod:`dermis.shaders.source` resolves includes, slots and options into one self-contained
  source (:func:`~dermis.shaders.source.assemble`, :func:`~dermis.shaders.source.assemble_hlsl`);
- :mod:`dermis.shaders.material` declares the skin material's parameters, from which the
  ``MATERIAL_UNIFORMS`` block is generated;
- :mod:`dermis.shaders.codes` declares the numbers Python and the shaders share (material classes,
  light types, probe modes, texture units), generated into the ``RENDER_CODES`` block.

These sit below both :mod:`dermis.render` and :mod:`dermis.bake` (the kit assembles the same
files), and import nothing from either.
"""
