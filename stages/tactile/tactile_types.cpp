// The tactile payload types are header-only; this unit keeps the library non-empty and
// checks that the header stands alone.
#include "stages/tactile/tactile_frame.h"
