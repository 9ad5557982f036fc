// cvio.cpp: non-PNG capture images through OpenCV (C++ behind a C interface).
// cv::imread decodes a whole image: docs/inputs.md says so; PNG stays streamed.
extern "C" {
#include "imgread.h"
#include "msg.h"
#include "tiffhead.h"
}

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstring>
#include <iostream>
#include <new>
#include <sstream>
#include <string>

struct sv_cv_image {
    cv::Mat mat;
    cv::Mat opaque;   // CV_8U, 1 where fully opaque; empty without alpha
};

// OpenCV 4.6 says why it refuses a file on std::cerr ("imread_('x'): can't
// read header: ...", and its "[ WARN:0@...]" log lines) and hands back an
// empty image: std::cerr is taken while it reads, so that the reason goes
// into the refusal rather than onto lines of its own before it. Only
// OpenCV writes to std::cerr here (the C code writes to stderr), and
// images open on the main thread, before the band threads start.
class cerr_capture {
  public:
    cerr_capture() : old_(std::cerr.rdbuf(text_.rdbuf())) {}
    ~cerr_capture() { std::cerr.rdbuf(old_); }
    std::string text() const { return text_.str(); }

  private:
    std::ostringstream text_;
    std::streambuf *old_;
};

// The captured lines without OpenCV's prefixes (its log line's "[ WARN:0@t]
// global FILE (LINE) FUNCTION ", imread's "imread_('PATH'): "), joined by
// "; "; empty where OpenCV said nothing
static std::string opencv_reason(const std::string &captured)
{
    std::istringstream in(captured);
    std::string line, out;
    while (std::getline(in, line)) {
        size_t at = line.find("imread_('");
        if (at != std::string::npos && (at = line.find("'): ", at)) != std::string::npos)
            line = line.substr(at + 4);
        else if (line.compare(0, 2, "[ ") == 0 && (at = line.find("] ")) != std::string::npos)
            line = line.substr(at + 2);
        while (!line.empty() && (line.back() == ' ' || line.back() == '\r'))
            line.pop_back();
        if (!line.empty())
            out += (out.empty() ? "" : "; ") + line;
    }
    if (out.size() > 400)
        out = out.substr(0, 397) + "...";
    return out;
}

extern "C" sv_cv_image *sv_cv_open(const char *path, const sv_tiff_layout *layout, int *width, int *height,
                                   int *channels, int *bits)
{
    sv_cv_image *im = new (std::nothrow) sv_cv_image;
    if (!im) {
        sv_error("out of memory");
        return nullptr;
    }
    // the TIFF header imgread.c read (NULL: not a TIFF, or no header read)
    const sv_tiff_layout *tl = layout;
    if (tl && tl->samples == 2) {
        // libtiff's RGBA path, which OpenCV takes for it, drops the alpha
        // and the low byte: refused rather than fitted as something else
        sv_error("'%s': a gray TIFF with alpha (2 samples a pixel), which OpenCV reads as 8-bit gray "
                 "without its alpha: save it as PNG (gray with alpha is read) or as an RGB or RGBA TIFF",
                 path);
        delete im;
        return nullptr;
    }
    if (tl && tl->samples == 4 && tl->extra == 0) {
        // OpenCV takes a fourth sample as opacity whatever ExtraSamples says:
        // unspecified data read as alpha would mask the pixels it is not at its top
        sv_error("'%s': an RGB TIFF whose fourth sample is unspecified data (ExtraSamples 0), which "
                 "OpenCV reads as opacity: save it as RGB, or with the sample marked alpha", path);
        delete im;
        return nullptr;
    }
    if (tl && tl->planar == 2 && tl->bits > 8 && tl->samples > 1) {
        // OpenCV 4.6 reads such planes as if interleaved: garbage, silently
        sv_error("'%s': a %d-bit TIFF with each channel in a plane of its own (PlanarConfiguration 2), "
                 "which OpenCV misreads: save it with the channels interleaved, or as PNG",
                 path, tl->bits);
        delete im;
        return nullptr;
    }
    if (tl && tl->photometric == 0 && tl->bits > 8) {
        // OpenCV hands out a 16-bit WhiteIsZero image's codes uninverted
        // (8-bit ones it inverts): the photograph's negative, silently
        sv_error("'%s': a %d-bit TIFF with white at zero (PhotometricInterpretation 0), which OpenCV "
                 "reads as its negative: save it with black at zero, or as PNG", path, tl->bits);
        delete im;
        return nullptr;
    }
    std::string said;
    try {
        cerr_capture capture;
        // UNCHANGED: the stored depth and channels (alpha shows) and no
        // EXIF rotation: a camera looking down records an
        // arbitrary orientation that may change between shots, and the
        // capture's frame is the stored image's (docs/inputs.md)
        im->mat = cv::imread(path, cv::IMREAD_UNCHANGED);
        said = opencv_reason(capture.text());
    } catch (const cv::Exception &e) {
        sv_error("'%s': OpenCV cannot read it: %s", path, e.what());
        delete im;
        return nullptr;
    }
    if (im->mat.empty()) {
        if (said.empty())
            sv_error("'%s': not an image that OpenCV can read", path);
        else
            sv_error("'%s': not an image that OpenCV can read (OpenCV: %s)", path, said.c_str());
        delete im;
        return nullptr;
    }
    if (!said.empty())   // read, with a remark: passed on, naming the file
        sv_warn("'%s': OpenCV: %s", path, said.c_str());
    int depth = im->mat.depth(), ch = im->mat.channels();
    if (tl && tl->bits > 8 && depth == CV_8U) {
        // any other layout OpenCV narrows (its RGBA fallback): the codes
        // would be the file's high bytes, quantised without a word
        sv_error("'%s': stores %d bits a sample, which OpenCV decodes to 8: save it as PNG",
                 path, tl->bits);
        delete im;
        return nullptr;
    }
    if (depth == CV_16F || depth == CV_32F || depth == CV_64F) {
        // float (a raw converter's linear TIFF): values, served as float
        // rows like OpenEXR's (bit depth 32)
        im->mat.convertTo(im->mat, CV_32F);
        depth = CV_32F;
    }
    if (depth != CV_8U && depth != CV_16U && depth != CV_32F) {
        sv_error("'%s': signed integer samples are not supported: use 8- or 16-bit unsigned or float "
                 "images", path);
        delete im;
        return nullptr;
    }
    if (ch != 1 && ch != 3 && ch != 4) {
        sv_error("'%s': %d channels as OpenCV reads it: captures must be gray, RGB or RGBA here (gray "
                 "with alpha is read from PNG and PAM)", path, ch);
        delete im;
        return nullptr;
    }
    if (ch == 4) {
        // BGRA: the opacity kept apart (as pngio.c does), for the capture
        // to mask and the mask image to read as background
        double top = depth == CV_8U ? 255 : depth == CV_16U ? 65535 : 1.0;
        cv::Mat alpha;
        cv::extractChannel(im->mat, alpha, 3);
        cv::compare(alpha, top, im->opaque, cv::CMP_GE);   // 255 where opaque
        im->opaque /= 255;
        cv::cvtColor(im->mat, im->mat, cv::COLOR_BGRA2RGB);
        ch = 3;
    } else if (ch == 3) {
        cv::cvtColor(im->mat, im->mat, cv::COLOR_BGR2RGB);
    }
    *width = im->mat.cols;
    *height = im->mat.rows;
    *channels = ch;
    *bits = depth == CV_8U ? 8 : depth == CV_16U ? 16 : 32;
    return im;
}

extern "C" int sv_cv_read_row_float(sv_cv_image *im, int y, float *row)
{
    if (y >= im->mat.rows)
        return sv_error("read past the last row");
    if (im->mat.depth() != CV_32F)
        return sv_error("not a float image");
    std::memcpy(row, im->mat.ptr<float>(y), sizeof(float) * (size_t)im->mat.cols * (size_t)im->mat.channels());
    return 0;
}

extern "C" int sv_cv_read_row(sv_cv_image *im, int y, uint16_t *row)
{
    if (y >= im->mat.rows)
        return sv_error("read past the last row");
    if (im->mat.depth() == CV_32F)
        return sv_error("a float image has no integer codes");
    size_t n = (size_t)im->mat.cols * (size_t)im->mat.channels();
    if (im->mat.depth() == CV_16U) {
        std::memcpy(row, im->mat.ptr<uint16_t>(y), n * 2);
    } else {
        const uint8_t *p = im->mat.ptr<uint8_t>(y);
        for (size_t i = 0; i < n; i++)
            row[i] = p[i];
    }
    return 0;
}

extern "C" size_t sv_cv_bytes(const sv_cv_image *im)
{
    return im->mat.total() * im->mat.elemSize() + im->opaque.total();
}

extern "C" const uint8_t *sv_cv_opacity(const sv_cv_image *im, int y)
{
    return im->opaque.empty() || y < 0 || y >= im->opaque.rows ? nullptr : im->opaque.ptr<uint8_t>(y);
}

extern "C" void sv_cv_close(sv_cv_image *im)
{
    delete im;
}
