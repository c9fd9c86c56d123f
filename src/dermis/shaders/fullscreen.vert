// fullscreen.vert: one triangle covering the viewport, for the deferred and post passes.
// Provides v_uv in [0, 1] (texture coordinates of the full-screen targets). No inputs: the three
// vertices come from gl_VertexID, so no vertex buffer is bound.

out vec2 v_uv;

void main() {
    vec2 corner = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    v_uv = corner;
    gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
}
