/* version.c - the library's version at run time (selfcal/version.h) */
#include "selfcal/version.h"

const char *
sc_version(void)
{
    return SELFCAL_VERSION_STRING;
}

int
sc_version_number(void)
{
    return SELFCAL_VERSION_NUMBER;
}
