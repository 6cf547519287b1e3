#version 330 core
// A light drag's relight (core/render/relight.py): one quad per square tile of the frame
// that holds any of the material's kept pixels, so the full-screen pass of each material
// shades its own tiles and not the frame (the others' pixels are discarded in mesh.frag).
in vec2 in_tile;           // the tile's lower-left corner, in pixels
uniform float u_tile;      // the tiles' side, in pixels
uniform vec2 u_frame_size;

void main() {
    // two triangles: (0,0) (1,0) (0,1), (0,1) (1,0) (1,1)
    int id = gl_VertexID;
    vec2 corner = vec2(float(id == 1 || id >= 4), float(id == 2 || id == 3 || id == 5));
    gl_Position = vec4((in_tile + corner * u_tile) / u_frame_size * 2.0 - 1.0, 0.0, 1.0);
}
