//! Python bindings for rnnik: conversion, errors and GIL release only (filled in by the Python package).
