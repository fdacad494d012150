#pragma once
// The one include for code that calls OpenGL. Only engine/gl/ (and the context code in engine/platform/) may
// include this; passes talk to GL through the wrappers declared next to it.
#include <glad/gl.h>
