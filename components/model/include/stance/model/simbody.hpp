// The one way stance includes Simbody: use this header, never <Simbody.h>.
//
// Debian's Simbody 3.7 is built without NDEBUG, and some of its headers lay
// out classes differently with NDEBUG (SimTKcommon/internal/StateImpl.h adds
// debug-only members to CacheEntryInfo under #ifndef NDEBUG). A Release
// build of ours defines NDEBUG, so including <Simbody.h> directly gives
// inline code that disagrees with the library about object layout and
// crashes inside System::realizeTopology(). This header includes Simbody with
// NDEBUG undefined (matching the library), then restores NDEBUG and assert().
#pragma once

#ifdef NDEBUG
#define STANCE_SIMBODY_RESTORE_NDEBUG
#undef NDEBUG
#endif

#include <Simbody.h>  // NOLINT: the only direct include

#ifdef STANCE_SIMBODY_RESTORE_NDEBUG
#define NDEBUG
#undef STANCE_SIMBODY_RESTORE_NDEBUG
#include <cassert>  // re-arm assert() with NDEBUG defined again
#endif
