/* consumer.c - uses the installed library: geodetic -> ECEF of the
 * equator/prime meridian point must be (a, 0, 0) exactly, and the linked
 * library's version must be the installed headers'. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <selfcal/selfcal.h>

int
main(void)
{
    double r[3];
    int st = sc_geodetic_to_ecef(0.0, 0.0, 0.0, r);
    int same = strcmp(sc_version(), SELFCAL_VERSION_STRING) == 0 &&
               sc_version_number() == SELFCAL_VERSION_NUMBER;
    printf("selfcal %s (headers %s): status %d (%s) r = %.3f %.3f %.3f\n", sc_version(),
           SELFCAL_VERSION_STRING, st, sc_strerror(st), r[0], r[1], r[2]);
    return (same && st == SC_OK && fabs(r[0] - SC_WGS84_A_M) < 1e-9 && fabs(r[1]) < 1e-9) ? 0 : 1;
}
