/* Stand-ins for the five libgfortran.so.3 entry points that JModelica's
 * 2017 FMUs import (Fortran WRITE statements in their bundled LAPACK error
 * handler). Current Debian ships only libgfortran.so.5, whose symbol
 * versions differ; these are reached only when LAPACK reports a wrong
 * argument, and then end the process with a message. */
#include <stdio.h>
#include <stdlib.h>
static void gone(const char *what) { fprintf(stderr, "libgfortran shim: %s called (a LAPACK argument error)\n", what); abort(); }
void _gfortran_st_write(void *p) { (void)p; gone("_gfortran_st_write"); }
void _gfortran_st_write_done(void *p) { (void)p; gone("_gfortran_st_write_done"); }
void _gfortran_concat_string(void) { gone("_gfortran_concat_string"); }
void _gfortran_transfer_character_write(void) { gone("_gfortran_transfer_character_write"); }
void _gfortran_transfer_integer_write(void) { gone("_gfortran_transfer_integer_write"); }
