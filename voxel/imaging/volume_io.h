#pragma once
// Reading and writing scan volumes (docs/method.md#modelling "Loading"), through ITK. ITK stays inside
// volume_io.cc: no ITK type appears here.
//
// Formats, chosen by the path:
//  - read: NIfTI (.nii, .nii.gz, .hdr/.img), NRRD (.nrrd, .nhdr, .seg.nrrd with one layer),
//    MetaImage (.mha, .mhd + its data file), and a DICOM series (a *folder* holding one series,
//    read through GDCM; slices are sorted by their position along the slice normal).
//  - write: NIfTI (.nii, .nii.gz), NRRD (.nrrd, .seg.nrrd) and MetaImage (.mha). Only single-file
//    formats are written, because a header + data pair (.nhdr, .mhd) cannot be renamed into place
//    atomically; a DICOM series of 2D slices is written by WriteDicomSeries.
//
// Geometry: spacing, origin and the direction cosines are kept, in the LPS world of voxel/imaging/volume.h.
//  - NRRD is written here (not by ITK), in 3D Slicer's and ITK's convention: `space:
//    left-posterior-superior`, `space directions` (the direction columns times the spacing), `space
//    origin` and `space units: "mm" "mm" "mm"`, every number in the shortest text that reads back to
//    the same double (-24.675, not teem's -24.675000000000001), gzip-encoded. An axis-aligned
//    volume (directions of 0 and ±1) reads back with the same origin and spacing to the bit.
//  - MetaImage (.mha) is written here too, in ITK's keys (Offset, ElementSpacing, TransformMatrix,
//    LPS; the format has no units key: mm by convention), its numbers as exact as NRRD's.
//  - NIfTI stores RAS (+x Right, +y Anterior); ITK's NIfTI IO negates the first two rows of the
//    sform/qform on reading and on writing, so a NIfTI and a DICOM of one patient agree here. Both
//    the qform and the sform are written (codes: scanner), xyzt_units says mm. NIfTI-1 keeps the
//    origin and the spacing as float32: on reading, each becomes the double of the shortest decimal
//    that reads back to the same float (the float nearest -24.675 reads as -24.675, not
//    -24.674999237060547), so a value of up to 7 significant digits comes back to the bit; a
//    double with more (0.30000000000000004) comes back rounded to its float (0.3).
//
// Pixel types: any scalar pixel type reads into ScalarImage (float; values beyond float precision
// are rounded). ReadLabelImage needs integer values in [0, 65535] and reports the first voxel
// that is not. Images with more than one component (RGB, vectors) or a fourth dimension of size > 1
// are rejected. A 2D image reads as one slice (dims.z = 1, spacing.z = 1 mm).
//
// Failure: a missing, corrupt, truncated or unsupported file gives a one-line Error naming the file
// (line 0); ITK's own warning output is silenced. Writes go to a temporary sibling that keeps the
// extension, then are renamed over the destination, so a failed write leaves no partial file.

#include <string>

#include "voxel/base/error.h"
#include "voxel/imaging/volume.h"

namespace jointsynth {

/// Reads a scalar volume from a file or a DICOM series folder.
Expected<ScalarImage> ReadScalarImage(const std::string& path);

/// Reads a label map (integer values 0 … 65535; 0 is background).
Expected<LabelImage> ReadLabelImage(const std::string& path);

/// Writes a scalar volume as float32. Pre: image.data.size() == image.geometry.size().
Expected<bool> WriteScalarImage(const ScalarImage& image, const std::string& path);

/// Writes a label map as uint16. Pre: image.data.size() == image.geometry.size().
Expected<bool> WriteLabelImage(const LabelImage& image, const std::string& path);

/// The geometry lines of the NRRD header that the volume and .seg.nrrd writers share, from the magic
/// line through `space origin` (each line ends in '\n'; the blank line that ends the header is not
/// included): NRRD0004, `type` (e.g. "float", "unsigned short"), dimension 3, space
/// left-posterior-superior, sizes, space directions, kinds, endian little, encoding gzip, space units
/// mm, space origin; numbers as FormatDouble prints them.
std::string NrrdHeader(const ImageGeometry& geometry, const std::string& type);

/// Writes `image` as a DICOM series of 2D slices (one file per k, named slice_0000.dcm …, MR
/// modality, one new series UID) into `folder`, which is created and must not already hold files.
/// Values are rounded to int16 (clamped to −32768 … 32767). Each slice carries its Image Position
/// (Patient), the Image Orientation (Patient) from the i and j direction columns, the pixel spacing
/// and the slice spacing. For tests and hand-offs; not atomic (a folder of files).
Expected<bool> WriteDicomSeries(const ScalarImage& image, const std::string& folder);

}  // namespace jointsynth
