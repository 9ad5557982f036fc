// cv_convert IN OUT [float|alpha|holes|cutout|raw]: re-encodes an image with OpenCV alone
// (cv::imread, cv::imwrite; the format from OUT's extension), so that the
// engine's OpenCV reader (src/cvio.cpp) can be checked against its own PNG
// reader on the same codes. Both sides stay in OpenCV's BGR order: nothing
// of the engine's channel handling is used here. "float" writes 32-bit
// float samples, code / largest code (uncompressed: OpenCV's default for
// three float channels is SGILOG, a lossy log encoding), "alpha" adds an
// opaque alpha channel, "holes" one whose first column is transparent (alpha 0, colour 0), "cutout" the
// same with the colour kept (only the alpha says "nothing here"), "raw" the
// codes as they are, uncompressed (a TIFF as large as its samples).
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <cstring>
#include <vector>

int main(int argc, char **argv)
{
    if (argc < 3 || argc > 4) {
        std::fprintf(stderr, "usage: cv_convert IN OUT [float|alpha|holes|cutout|raw]\n");
        return 2;
    }
    cv::Mat m = cv::imread(argv[1], cv::IMREAD_UNCHANGED);
    if (m.empty()) {
        std::fprintf(stderr, "cv_convert: cannot read %s\n", argv[1]);
        return 2;
    }
    if (argc == 4 && !std::strcmp(argv[3], "float")) {
        // code / largest code in double, then rounded to float once: the
        // value a linear PNG's code means (docs/inputs.md)
        double top = m.depth() == CV_16U ? 65535 : 255;
        m.convertTo(m, CV_64F);
        m /= top;
        m.convertTo(m, CV_32F);
    } else if (argc == 4 && (!std::strcmp(argv[3], "alpha") || !std::strcmp(argv[3], "holes") ||
                           !std::strcmp(argv[3], "cutout"))) {
        cv::cvtColor(m, m, m.channels() == 1 ? cv::COLOR_GRAY2BGRA : cv::COLOR_BGR2BGRA);
        if (!std::strcmp(argv[3], "holes"))   // the first column transparent, colour 0
            m.col(0).setTo(cv::Scalar::all(0));
        if (!std::strcmp(argv[3], "cutout")) {   // the first column transparent, colour kept
            std::vector<cv::Mat> planes;
            cv::split(m, planes);
            planes[3].col(0).setTo(cv::Scalar::all(0));
            cv::merge(planes, m);
        }
    }
    else if (argc == 4 && std::strcmp(argv[3], "raw")) {
        std::fprintf(stderr, "cv_convert: unknown mode %s\n", argv[3]);
        return 2;
    }
    std::vector<int> params;
    if (m.depth() == CV_32F || (argc == 4 && !std::strcmp(argv[3], "raw")))
        params = {cv::IMWRITE_TIFF_COMPRESSION, 1};   // COMPRESSION_NONE: the values exactly
    try {
        if (!cv::imwrite(argv[2], m, params)) {
            std::fprintf(stderr, "cv_convert: cannot write %s\n", argv[2]);
            return 2;
        }
    } catch (const cv::Exception &e) {
        std::fprintf(stderr, "cv_convert: %s: %s\n", argv[2], e.what());
        return 2;
    }
    return 0;
}
