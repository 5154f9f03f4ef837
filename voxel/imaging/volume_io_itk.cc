// The only translation unit that includes ITK (and GDCM) headers; see volume_io_itk.h for why it
// is separate from volume_io.cc. ITK's IO factories are registered explicitly here, instead of
// through UseITK.cmake's generated register manager, so that ITK's include directories and
// compile definitions stay private to this file.
#include "voxel/imaging/volume_io_itk.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <gdcmTrace.h>
#include <itkGDCMImageIO.h>
#include <itkGDCMImageIOFactory.h>
#include <itkGDCMSeriesFileNames.h>
#include <itkImage.h>
#include <itkImageFileReader.h>
#include <itkImageFileWriter.h>
#include <itkImageIOFactory.h>
#include <itkImageSeriesReader.h>
#include <itkImageSeriesWriter.h>
#include <itkMetaDataObject.h>
#include <itkMetaImageIOFactory.h>
#include <itkNiftiImageIOFactory.h>
#include <itkNrrdImageIOFactory.h>
#include <itkOutputWindow.h>

namespace jointsynth::itk_io {
namespace {

namespace fs = std::filesystem;

// Swallows every message ITK would print (warnings from the NIfTI and series readers, and the
// "generic output window"), so that a failure reaches the user only as our one-line Error.
class SilentOutputWindow : public itk::OutputWindow {
 public:
  using Self = SilentOutputWindow;
  using Pointer = itk::SmartPointer<Self>;
  itkNewMacro(Self)
  void DisplayText(const char*) override {}
  void DisplayErrorText(const char*) override {}
  void DisplayWarningText(const char*) override {}
  void DisplayGenericOutputText(const char*) override {}
  void DisplayDebugText(const char*) override {}
};

void InitialiseItkOnce() {
  static std::once_flag once;
  std::call_once(once, [] {
    itk::NiftiImageIOFactory::RegisterOneFactory();
    itk::NrrdImageIOFactory::RegisterOneFactory();
    itk::MetaImageIOFactory::RegisterOneFactory();
    itk::GDCMImageIOFactory::RegisterOneFactory();
    itk::OutputWindow::SetInstance(SilentOutputWindow::New());
    itk::Object::GlobalWarningDisplayOff();
    gdcm::Trace::WarningOff();
    gdcm::Trace::ErrorOff();
    gdcm::Trace::DebugOff();
  });
}

// The NIfTI library and MetaIO print some errors straight to stderr (e.g. "** ERROR: NWAD: wrote
// only ... bytes", "MetaImage: M_Read: Error parsing file"), bypassing ITK's output window; the
// failure reaches the user as our one-line Error instead. While an ITK read or write runs, fd 2
// points at /dev/null (serialised: fd 2 is process-wide).
class ScopedSilentStderr {
 public:
  ScopedSilentStderr() : lock_(Mutex()) {
    std::fflush(stderr);
    saved_ = ::dup(STDERR_FILENO);
    const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (saved_ >= 0 && null >= 0) ::dup2(null, STDERR_FILENO);
    if (null >= 0) ::close(null);
  }
  ~ScopedSilentStderr() {
    std::fflush(stderr);
    std::cerr.flush();
    if (saved_ >= 0) {
      ::dup2(saved_, STDERR_FILENO);
      ::close(saved_);
    }
  }
  ScopedSilentStderr(const ScopedSilentStderr&) = delete;
  ScopedSilentStderr& operator=(const ScopedSilentStderr&) = delete;

 private:
  static std::mutex& Mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  int saved_ = -1;
};

constexpr unsigned kDim = 3;
template <class T>
using ItkImage = itk::Image<T, kDim>;

// `line` without a leading "Name: " (an identifier, then ": "), if it has one and more follows.
std::string DropLeadingName(const std::string& line) {
  size_t i = 0;
  while (i < line.size() && (std::isalnum(static_cast<unsigned char>(line[i])) || line[i] == '_')) ++i;
  if (i == 0 || line.compare(i, 2, ": ") != 0 || i + 2 >= line.size()) return line;
  return line.substr(i + 2);
}

// An ITK exception's description as one line that says what is wrong. ITK's text starts with the
// severity, the class and the object's address ("itk::ERROR: NrrdImageIO(0x55d0...): ReadImageInformation:
// Error reading F:"); for NRRD, teem's reasons follow on their own lines ("[nrrd] nrrdLoad: trouble
// reading ...", ..., "[nrrd] _nrrdReadNrrdParse_type: couldn't parse type \"banana\""), the innermost
// last. The severity, address and method are dropped, and the innermost reason (without its function
// name) replaces a bare "Error reading F:" or follows the first line.
std::string OneLine(const itk::ExceptionObject& e) {
  std::istringstream in(e.GetDescription() ? e.GetDescription() : "");
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    const size_t a = line.find_first_not_of(" \t\r");
    if (a == std::string::npos) continue;
    const size_t b = line.find_last_not_of(" \t\r");
    lines.push_back(line.substr(a, b - a + 1));
  }
  if (lines.empty()) return "unknown ITK error";
  std::string first = lines.front();
  for (std::string_view prefix : {"itk::ERROR: ", "ITK ERROR: ", "itk::WARNING: "})
    if (first.starts_with(prefix)) first.erase(0, prefix.size());
  if (const size_t open = first.find("(0x"); open != std::string::npos) {
    const size_t close = first.find("): ", open);
    if (close != std::string::npos && first.find(' ') > open) first.erase(0, close + 3);
  }
  first = DropLeadingName(first);
  std::string reason;
  for (size_t i = lines.size(); i-- > 1 && reason.empty();) {
    if (lines[i].front() != '[') continue;
    const size_t tag = lines[i].find("] ");
    if (tag != std::string::npos) reason = DropLeadingName(lines[i].substr(tag + 2));
  }
  if (reason.empty()) return first;
  if (first.rfind("Error reading ", 0) == 0 && first.back() == ':') return reason;
  return first + ": " + reason;
}

template <class T>
RawGeometry GeometryOf(const ItkImage<T>& image) {
  RawGeometry g;
  const auto size = image.GetLargestPossibleRegion().GetSize();
  for (unsigned a = 0; a < kDim; ++a) {
    g.dims[a] = static_cast<int>(size[a]);
    g.spacing_mm[a] = image.GetSpacing()[a];
    g.origin_mm[a] = image.GetOrigin()[a];
    for (unsigned b = 0; b < kDim; ++b) g.direction[3 * a + b] = image.GetDirection()[a][b];
  }
  return g;
}

template <class T>
typename ItkImage<T>::Pointer ToItk(const RawGeometry& g, const T* data) {
  auto out = ItkImage<T>::New();
  typename ItkImage<T>::SizeType size;
  typename ItkImage<T>::SpacingType spacing;
  typename ItkImage<T>::PointType origin;
  typename ItkImage<T>::DirectionType direction;
  size_t n = 1;
  for (unsigned a = 0; a < kDim; ++a) {
    size[a] = static_cast<itk::SizeValueType>(g.dims[a]);
    n *= static_cast<size_t>(g.dims[a]);
    spacing[a] = g.spacing_mm[a];
    origin[a] = g.origin_mm[a];
    for (unsigned b = 0; b < kDim; ++b) direction[a][b] = g.direction[3 * a + b];
  }
  typename ItkImage<T>::RegionType region;
  region.SetSize(size);
  out->SetRegions(region);
  out->SetSpacing(spacing);
  out->SetOrigin(origin);
  out->SetDirection(direction);
  out->Allocate();
  std::copy(data, data + n, out->GetBufferPointer());
  return out;
}

// Checks the file's own description (components, dimensions) before reading the pixels.
std::string CheckImageIo(const itk::ImageIOBase& io) {
  if (io.GetNumberOfComponents() != 1) {
    return "has " + std::to_string(io.GetNumberOfComponents()) +
           " components per voxel; expected a scalar image (1 component)";
  }
  for (unsigned d = kDim; d < io.GetNumberOfDimensions(); ++d) {
    if (io.GetDimensions(d) > 1) {
      return "is a " + std::to_string(io.GetNumberOfDimensions()) + "D image (dimension " +
             std::to_string(d + 1) + " has " + std::to_string(io.GetDimensions(d)) +
             " entries); expected a 3D volume";
    }
  }
  return "";
}

// Reads a file (not a folder) as pixel type T, converting from whatever the file stores.
template <class T>
std::string ReadFile(const std::string& path, typename ItkImage<T>::Pointer* out) {
  itk::ImageIOBase::Pointer io =
      itk::ImageIOFactory::CreateImageIO(path.c_str(), itk::IOFileModeEnum::ReadMode);
  if (!io) {
    return "cannot read: not a NIfTI (.nii, .nii.gz), NRRD (.nrrd, .nhdr) or MetaImage "
           "(.mha, .mhd) file, or its header is corrupt";
  }
  try {
    io->SetFileName(path);
    io->ReadImageInformation();
    if (std::string err = CheckImageIo(*io); !err.empty()) return err;
    auto reader = itk::ImageFileReader<ItkImage<T>>::New();
    reader->SetImageIO(io);
    reader->SetFileName(path);
    reader->Update();
    *out = reader->GetOutput();
    return "";
  } catch (const itk::ExceptionObject& e) {
    return "cannot read: " + OneLine(e);
  } catch (const std::exception& e) {
    return std::string("cannot read: ") + e.what();
  }
}

// Reads the one DICOM series in `folder`; slices are ordered by their position along the normal
// (GDCM's IPP sorter inside GDCMSeriesFileNames).
template <class T>
std::string ReadDicomFolder(const std::string& folder, typename ItkImage<T>::Pointer* out) {
  try {
    auto names = itk::GDCMSeriesFileNames::New();
    names->SetUseSeriesDetails(true);
    names->SetDirectory(folder);
    const std::vector<std::string>& uids = names->GetSeriesUIDs();
    if (uids.empty()) return "is a folder without a DICOM series";
    if (uids.size() > 1) {
      return "holds " + std::to_string(uids.size()) +
             " DICOM series; expected a folder with exactly one";
    }
    const std::vector<std::string> files = names->GetFileNames(uids.front());
    if (files.empty()) return "is a folder without DICOM slices";
    auto dicom_io = itk::GDCMImageIO::New();
    auto reader = itk::ImageSeriesReader<ItkImage<T>>::New();
    reader->SetImageIO(dicom_io);
    reader->SetFileNames(files);
    reader->Update();
    if (dicom_io->GetNumberOfComponents() != 1) {
      return "DICOM series is not greyscale (" + std::to_string(dicom_io->GetNumberOfComponents()) +
             " components per voxel)";
    }
    typename ItkImage<T>::Pointer image = reader->GetOutput();
    // ITK warns (silenced here) and records the deviation when the slice positions are not evenly
    // spaced; a single spacing would then misplace slices, so refuse.
    double deviation = 0;
    if (itk::ExposeMetaData<double>(image->GetMetaDataDictionary(),
                                    "ITK_non_uniform_sampling_deviation", deviation)) {
      std::ostringstream msg;
      msg << "DICOM slices are not evenly spaced (deviation " << deviation
          << " mm) or slices are missing; expected a uniform series";
      return msg.str();
    }
    *out = image;
    return "";
  } catch (const itk::ExceptionObject& e) {
    return "cannot read the DICOM series: " + OneLine(e);
  } catch (const std::exception& e) {
    return std::string("cannot read the DICOM series: ") + e.what();
  }
}

template <class T>
std::string ReadAny(const std::string& path, RawGeometry* geometry, std::vector<T>* data) {
  InitialiseItkOnce();
  const ScopedSilentStderr silent;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) return "no such file or folder";
  typename ItkImage<T>::Pointer image;
  std::string err;
  if (fs::is_directory(status)) {
    err = ReadDicomFolder<T>(path, &image);
  } else if (!fs::is_regular_file(status)) {
    err = "is not a regular file";
  } else {
    err = ReadFile<T>(path, &image);
  }
  if (!err.empty()) return err;
  *geometry = GeometryOf(*image);
  const size_t n = image->GetLargestPossibleRegion().GetNumberOfPixels();
  const T* buffer = image->GetBufferPointer();
  data->assign(buffer, buffer + n);
  return "";
}

template <class T>
std::string WriteAny(const RawGeometry& geometry, const T* data, const std::string& path) {
  InitialiseItkOnce();
  const ScopedSilentStderr silent;
  try {
    auto writer = itk::ImageFileWriter<ItkImage<T>>::New();
    writer->SetInput(ToItk(geometry, data));
    writer->SetFileName(path);
    writer->SetUseCompression(true);  // NRRD (gzip) and MHA (zlib); .nii.gz is always compressed
    writer->Update();
  } catch (const itk::ExceptionObject& e) {
    return "cannot write: " + OneLine(e);
  }
  return "";
}

}  // namespace

std::string ReadAsFloat(const std::string& path, RawGeometry* geometry, std::vector<float>* data) {
  return ReadAny(path, geometry, data);
}

std::string ReadAsDouble(const std::string& path, RawGeometry* geometry, std::vector<double>* data) {
  return ReadAny(path, geometry, data);
}

std::string WriteFloat(const RawGeometry& geometry, const float* data, const std::string& path) {
  return WriteAny(geometry, data, path);
}

std::string WriteUInt16(const RawGeometry& geometry, const uint16_t* data, const std::string& path) {
  return WriteAny(geometry, data, path);
}

std::string WriteDicomInt16(const RawGeometry& geometry, const int16_t* data,
                            const std::vector<std::string>& files) {
  InitialiseItkOnce();
  try {
    auto dicom_io = itk::GDCMImageIO::New();
    // One GDCMImageIO for all slices: it generates one Study/Series/Frame-of-Reference UID and
    // reuses it, so the files form one series. The series writer adds each slice's position
    // (ITK_Origin), spacing and direction to the IO's dictionary before each file.
    itk::MetaDataDictionary& dict = dicom_io->GetMetaDataDictionary();
    itk::EncapsulateMetaData<std::string>(dict, "0008|0060", "MR");
    itk::EncapsulateMetaData<std::string>(dict, "0008|103e", "jointsynth");
    auto writer = itk::ImageSeriesWriter<ItkImage<int16_t>, itk::Image<int16_t, 2>>::New();
    writer->SetInput(ToItk(geometry, data));
    writer->SetImageIO(dicom_io);
    writer->SetFileNames(files);
    writer->Update();
  } catch (const itk::ExceptionObject& e) {
    return "cannot write the DICOM series: " + OneLine(e);
  }
  return "";
}

}  // namespace jointsynth::itk_io
