// GLSL side of the shared-source convention (the C++ side is
// libcloudsky/src/model/cloud_model.hpp): scalars are `real`, inout parameters CSK_INOUT.
#ifndef CSK_GLSL_PRELUDE
#define CSK_GLSL_PRELUDE
#define real float
#define CSK_INOUT(T) inout T
#endif
