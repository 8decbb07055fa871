# config.mk - build settings for sisr (included by Makefile).  Override on the command line:
#   make CC=clang OPT=-O0\ -g   make install PREFIX=/usr DESTDIR=/tmp/pkg

CC      ?= cc
AR      ?= ar
ARFLAGS  = rcs
INSTALL ?= install

CSTD  = -std=c11
OPT   = -O2
WARN  = -Wall -Wextra -Wshadow -Wstrict-prototypes -Wvla -Wformat=2
# Bit-identical floating point across compilers and machines: no fused multiply-add.
FP    = -ffp-contract=off
INCS  = -Iinclude
DEPFLAGS = -MMD -MP

# -Werror in CI (CI=true) or on request (WERROR=1)
ifeq ($(CI),true)
WERROR_FLAG = -Werror
endif
ifeq ($(WERROR),1)
WERROR_FLAG = -Werror
endif

# Libraries, through pkg-config.  The codec (libsisr, sisrz, unsisrz) needs FFTW and zstd
# only; BLAS and LAPACK are for the analysis tool and the benchmark's baselines (PCA, SVD).
# OpenBLAS is built NO_LAPACKE on Debian: lapacke is separate.
PKGS = fftw3 libzstd
LA_PKGS = openblas lapacke
PKG_CONFIG ?= pkg-config

PREFIX     ?= /usr/local
BINDIR     ?= $(PREFIX)/bin
LIBDIR     ?= $(PREFIX)/lib
INCLUDEDIR ?= $(PREFIX)/include
MANDIR     ?= $(PREFIX)/share/man
PKGCONFIGDIR ?= $(LIBDIR)/pkgconfig

BUILD = build
