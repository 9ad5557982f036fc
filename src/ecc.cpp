// ecc.cpp: the ECC step through OpenCV (C++ behind the C interface of align.h),
// coarse to fine: ECC is a local method, and shifts of several pixels lie
// outside its reach at full resolution.
extern "C" {
#include "align.h"
#include "msg.h"
}

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <vector>

// Between pyramid levels (OpenCV: pixel centres at integers): level l+1
// halves the image, x' = (x + 0.5) / 2 - 0.5, so W' = T W T^-1.
static cv::Mat conj_half(const cv::Mat &w3, bool down)
{
    cv::Mat T = (cv::Mat_<double>(3, 3) << 0.5, 0, -0.25, 0, 0.5, -0.25, 0, 0, 1);
    cv::Mat r = down ? T * w3 * T.inv() : T.inv() * w3 * T;
    return r / r.at<double>(2, 2);
}

// Where a mask of valid pixels (255) lets ECC look: eroded by `margin`
// pixels, since the filtering around it (ECC's own 5x5 blur: 3; the detail
// pass's Gaussian of 4: 6, where measured best of 0-12 on
// tests/test_align.sh's cut-out) spreads the edge of a filled region into
// its neighbours, and that edge, the same in every image, pulls the warp
// towards none.
static cv::Mat eroded(const cv::Mat &valid, int margin)
{
    cv::Mat out;
    cv::erode(valid, out, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * margin + 1, 2 * margin + 1)),
              cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(255));
    return out;
}

extern "C" int sv_ecc(const float *templ, const float *image, const unsigned char *valid, int width,
                      int height, int model, int iterations, double epsilon, double warp[9], double *cc)
{
    static const int motions[] = {cv::MOTION_TRANSLATION, cv::MOTION_EUCLIDEAN, cv::MOTION_AFFINE,
                                  cv::MOTION_HOMOGRAPHY};
    const bool h = model == SV_MOTION_HOMOGRAPHY;
    try {
        std::vector<cv::Mat> t(1), i(1), m(1);
        t[0] = cv::Mat(height, width, CV_32F, const_cast<float *>(templ)).clone();
        i[0] = cv::Mat(height, width, CV_32F, const_cast<float *>(image)).clone();
        if (valid)
            m[0] = cv::Mat(height, width, CV_8U, const_cast<unsigned char *>(valid)) * 255;

        while (t.size() < 4 && t.back().cols >= 128 && t.back().rows >= 128) {
            cv::Mat a, b, c;
            cv::pyrDown(t.back(), a);
            cv::pyrDown(i.back(), b);
            if (valid)   // valid where every pixel under the 5x5 kernel was
                cv::resize(eroded(m.back(), 2), c, a.size(), 0, 0, cv::INTER_NEAREST);
            t.push_back(a);
            i.push_back(b);
            m.push_back(c);
        }
        cv::Mat w3(3, 3, CV_64F);
        for (int k = 0; k < 9; k++)
            w3.at<double>(k / 3, k % 3) = warp[k];
        for (size_t l = 1; l < t.size(); l++)
            w3 = conj_half(w3, true);
        cv::TermCriteria crit(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, iterations, epsilon);
        auto ecc = [&](const cv::Mat &a, const cv::Mat &b, const cv::Mat &mask, int blur) {
            cv::Mat w, wd;
            w3(cv::Rect(0, 0, 3, h ? 3 : 2)).convertTo(w, CV_32F);
            if (mask.empty())
                *cc = cv::findTransformECC(a, b, w, motions[model], crit, cv::noArray(), blur);
            else
                *cc = cv::findTransformECC(a, b, w, motions[model], crit, mask, blur);
            w.convertTo(wd, CV_64F);
            wd.copyTo(w3(cv::Rect(0, 0, 3, h ? 3 : 2)));
        };
        // coarse to fine on the images as they are: within a pixel or so
        for (int l = (int)t.size() - 1; l >= 0; l--) {
            ecc(t[l], i[l], valid ? eroded(m[l], 3) : cv::Mat(), 5);
            if (l > 0)
                w3 = conj_half(w3, false);
        }
        // then on their fine detail (what a Gaussian of 4 pixels leaves
        // out): the light moves between images and its broad highlights
        // with it, which would pull the warp
        cv::Mat tb, ib;
        cv::GaussianBlur(t[0], tb, cv::Size(0, 0), 4.0);
        cv::GaussianBlur(i[0], ib, cv::Size(0, 0), 4.0);
        // the detail, unblurred: the last hundredths of a pixel
        ecc(t[0] - tb, i[0] - ib, valid ? eroded(m[0], 6) : cv::Mat(), 1);
        for (int k = 0; k < 9; k++)
            warp[k] = w3.at<double>(k / 3, k % 3);
    } catch (const cv::Exception &e) {
        return sv_error("ECC did not converge: %s", e.err.c_str());
    }
    return 0;
}
