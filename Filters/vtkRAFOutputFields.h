/**
 * @file vtkRAFOutputFields.h
 * @brief The field data of a RAF image (raf::OutputFields, rafOutputFields.h) in a vtkFieldData:
 * the only writer (the RayAttenuation filter, vtkRAFStoreReader) and reader
 * (vtkRAFStoreWriter) of those arrays in C++. docs/fielddata.md.
 */
#ifndef vtkRAFOutputFields_h
#define vtkRAFOutputFields_h

#include "rafOutputFields.h"

class vtkFieldData;

namespace vtkRAFOutputFields
{
/// Adds (replaces) the arrays of `fields` in `fd`, and raf_row_order.
void Write(vtkFieldData* fd, const raf::OutputFields& fields);

/// The fields `fd` holds (unset where an array is absent or malformed).
raf::OutputFields Read(vtkFieldData* fd);

/// Whether `fd` holds a valid raf_range (what a writer needs at least).
bool HasRange(vtkFieldData* fd);

/// A string array's first value ("" when absent).
std::string String(vtkFieldData* fd, const char* name);
}

#endif
