/* Library version; see gss_version.h. */
#include "gss_version.h"

const char *gss_version(void) { return GSS_VERSION_STRING; }
